"""Layer 5, jobs done with a rig through the device layer: calibrate (sensor ellipse,
zero, output stage), csvlog (telemetry to CSV), plot (CSV to PNG), flash (upload the
firmware). Used by the CLI and the demo; imports nothing above the device layer.
"""
