"""The ``ilc`` command line: argument parsing, one handler per command, exit codes."""
