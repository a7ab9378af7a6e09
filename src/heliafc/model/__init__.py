"""heliafc.model."""
