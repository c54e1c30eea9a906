"""Spline cages: a mesh deformed by the smooth limit surface of a cage (OpenSubdiv)."""
