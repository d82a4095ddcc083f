"""Matchers are found here by dynamic_load."""
