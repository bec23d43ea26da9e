"""Examples that live outside the package (``examples.point_mass``: bring your own task)."""
