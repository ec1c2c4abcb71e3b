# tools: executables (filled in as the nodes land).
