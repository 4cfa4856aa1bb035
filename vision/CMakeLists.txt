# vision/: see the issue that builds it.
