"""The add-on's Blender-free layer: the extension, presets, attributes, takes, scenes, reports
and metrics.

Nothing under ``scuttle.io`` imports ``bpy``, so it can be used and tested by any Python 3.11
that can load the compiled ``_scuttle`` extension.
"""
