# The estimation and mapping core. Knows nothing about files or command lines.
