"""Test data: robot files and reference outputs (README.md)."""
