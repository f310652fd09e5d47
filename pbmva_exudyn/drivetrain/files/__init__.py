"""Model files (the TOML schema and its reader) and saved results (headed NPZ and JSON)."""
