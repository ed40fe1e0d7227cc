"""Interchange with other robot tools: D-H -> origin/axis joints, URDF import, URDF and
MJCF export (docs/formats.md, "Joint frames" and "URDF and MJCF")."""
