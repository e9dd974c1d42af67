# Readers and writers. Know nothing about estimation.
