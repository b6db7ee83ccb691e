# tests for training
