"""System tests of meeso: one suite for the virtual bench (default) and a real rig (--port)."""
