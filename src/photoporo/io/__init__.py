"""Files: atomic writes (:mod:`.files`), transactional results folders (:mod:`.results_folder`),
case and sweep TOML files (:mod:`.casefile`). Nothing is imported here: import the modules."""
