# tests for physics
