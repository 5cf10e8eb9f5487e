"""Figures of a model run (:mod:`.run_figures`: Fig. 4, 5b, 6b, 8b) and saving any figure
(:mod:`.save`: --figure-format png | pdf | svg, atomic).

Nothing is imported here: import the modules. :mod:`.save`, which every command's parser
imports for the ``--figure-format`` option, imports neither xarray nor matplotlib; neither
module selects a matplotlib backend.
"""
