"""The passes of ``gba_to_ldba.pipeline``, one module each: a function from ``PartialLDBA`` to
``PartialLDBA`` (same language; the input itself when it does not apply), its contract in
the module docstring. ``complete`` ends the pipeline with the validated ``LDBA``."""
