version: 1
name: !!python/object/apply:os.system ["echo owned"]
sheet: {width: 100mm, height: 100mm}
design: {kind: circle, radius: 30}
