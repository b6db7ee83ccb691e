# tests for twin
