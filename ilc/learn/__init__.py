"""Learning control: plants, update laws, learning runs, references, lifted error operators
and their eigen-analysis (thesis chapters 2, 4 and 5)."""
