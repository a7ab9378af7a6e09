"""Cross-cutting helpers used by every layer above the model: files, progress, processes,
provenance, text. Each job has exactly one helper here; nothing here imports heliafc."""
