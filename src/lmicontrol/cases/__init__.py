"""Case studies: problem, design, verification and simulation functions of each design, read from config."""
