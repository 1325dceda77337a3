"""The robosim language grammar (robosim.lark), shipped as package data."""
