"""The `meeso` command line (entry point: meeso.cli.main:main)."""
