"""Inputs and the registries every layer reads: parameters, outputs, statuses, units, vehicles and their TOML files (the bottom layer)."""
