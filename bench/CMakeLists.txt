# Benchmarks: separate programs that print JSON (never timed tests).
