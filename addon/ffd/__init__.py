"""FFD lattices: the Sederberg-Parry free-form deformation as a stack deformer."""
