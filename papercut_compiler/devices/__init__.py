"""Device profiles (data files beside this module) and the scene's machine settings."""
