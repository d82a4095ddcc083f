"""A small stand-in of HLoc's matcher interface for tests/python (written for the test, no HLoc code)."""
