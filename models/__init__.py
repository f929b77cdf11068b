"""Trained and calibrated artefacts, installed as ``sinkenv.models`` (see README.md here)."""
