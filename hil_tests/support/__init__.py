"""Helpers shared by the hil_tests: the device under test, telemetry analysis, models."""
