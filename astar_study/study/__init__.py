"""The thesis's claims as experiments: its numbers, the runners, Chapter 5, the density
sweeps, the audit and the Moving AI scenario runs, and where their outputs go."""
