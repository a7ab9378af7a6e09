"""heliafc.cli."""
