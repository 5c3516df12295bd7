"""Layer 2, the device protocol and transport: talking to one board (or anything that
speaks the protocol) over a serial line.

protocol (the one protocol client: framing, CRC checks, parsing, error classes by
code, the request loop), transport (the serial port and its reader thread), ports
(finding the Due), rig (the typed API), connect (open + identify). Imports only
meeso.errors and meeso.contract below it (docs/architecture.md).
"""
