"""The model layer: a validated spec compiled once into the immutable Mechanism
(``compile.compile_mechanism``).
"""
