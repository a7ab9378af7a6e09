"""heliafc."""
