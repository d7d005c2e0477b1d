"""The add-on's Blender layer: properties, operators, panels, scene reading and keyframe writing."""
