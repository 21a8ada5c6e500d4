# OSMesa conformance tests (being written)
