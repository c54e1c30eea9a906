"""Blendshapes: native shape-key mixing, weight solving, PCA bases and lip sync."""
