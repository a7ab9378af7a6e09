"""heliafc.sim."""
