"""The file fuzzer: mutated mesh files through load, feature_edges, draw
and write_svg.  ``seeds`` makes the valid files, ``mutations`` breaks them,
``harness`` runs one case, ``run`` runs many in watched worker processes
(``make sanitize`` runs it under ASan and UBSan)."""
