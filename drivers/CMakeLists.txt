# drivers/: see the issue that builds it.
