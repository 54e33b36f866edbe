"""Studies built on the model and the dynamics: the paper's example and tables,
finite tip radii, and surveys of random grasps."""
