"""Scenes: many characters on one floor, their cameras and where the crowd stands."""
