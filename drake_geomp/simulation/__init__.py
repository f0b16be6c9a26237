"""Drake diagrams that evaluate gaits: the reconstruction LeafSystem, free fall and drag-field multibody simulations."""
