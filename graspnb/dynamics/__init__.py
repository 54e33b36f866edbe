"""The dynamic check: pymunk models of a grasp and r* from simulated motion alone.

This layer uses the grasp's data and the contact potential of :mod:`graspnb.model`, never
the stability analysis it is meant to check, nor the paper's results (the Fig. 1 models
are built in :mod:`graspnb.studies.paper`); an import contract keeps it so.

* ``base``: settings, errors, the recording and the slow mode every model shares;
* ``simulation``: the paper's multibody model (constraints and sprung sliders) and a
  force model from the contact potential;
* ``collision``: pymunk's own contacts, built by ``collision_scene``; ``geometry``: plane
  geometry;
* ``sticking``: contacts that stick, in pymunk;
* ``identification``: the matrix-pencil fit of a recorded response;
* ``threshold``: r* over any of the models.
"""
