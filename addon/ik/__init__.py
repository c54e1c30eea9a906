"""IK chains on armatures: native CCD, Jacobian (DLS, pseudo-inverse) and analytic limb IK, solved live."""
