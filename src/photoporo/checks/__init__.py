"""Input checks: validation of values and files (:mod:`.validation`), the pre-run plausibility
check for unit mistakes (:mod:`.plausibility`). Nothing is imported here (parameters imports
:mod:`.validation`, and :mod:`.plausibility` imports parameters): import the modules."""
