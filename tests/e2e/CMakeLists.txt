# CLI end-to-end tests (added by each command).
