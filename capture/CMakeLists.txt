# Frame sources (one folder each) arrive with the installation-runtime issue.
