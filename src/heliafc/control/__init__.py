"""heliafc.control."""
