"""The model: the contact (Eqs. 1-5), the grasp (Eqs. 6-7) and its stability.

This layer imports nothing from the rest of the package (beyond input checks):
the dynamic check in :mod:`graspnb.dynamics` and the studies in
:mod:`graspnb.studies` build on it, never the other way round.
"""
