# One thin main per command; each is added by the issue that builds it.
