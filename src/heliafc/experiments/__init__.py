"""heliafc.experiments."""
