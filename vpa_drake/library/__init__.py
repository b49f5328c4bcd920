"""The motion library: sources, the committed split, checks and the build (`vpa library`)."""
