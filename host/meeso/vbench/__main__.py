"""`python -m meeso.vbench`: the virtual bench as a process (see the package docstring)."""

from . import main

raise SystemExit(main())
