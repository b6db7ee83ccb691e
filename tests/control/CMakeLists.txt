# tests for control
