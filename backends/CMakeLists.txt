# Renderer backends (one folder each) arrive with the backends issue.
