"""Co-simulation tooling: generic FMI master (master.py), build and study scripts."""
