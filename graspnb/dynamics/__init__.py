"""The dynamic check: pymunk models of a grasp and r* from simulated motion alone.

This layer uses the grasp's data and the contact potential of
:mod:`graspnb.model`, never the stability analysis it is meant to check, nor
the paper's results (the Fig. 1 models are built in :mod:`graspnb.studies.paper`).
"""
