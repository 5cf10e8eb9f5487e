"""A run's results in memory: the Dataset and its summary (:mod:`.dataset`), the finite-strain
fields (:mod:`.finite_strain_fields`), the saturation profile's shape (:mod:`.saturation_shape`)
and the paper's reported values (:mod:`.paper_values`). Files are :mod:`photoporo.io`."""
