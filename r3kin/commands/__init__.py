"""Sub-commands of the ``r3kin`` command line, one module each (see r3kin.cli)."""
