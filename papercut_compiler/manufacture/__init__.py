"""Manufacturability: can the design really be cut (bridges, holes, strips)?"""
