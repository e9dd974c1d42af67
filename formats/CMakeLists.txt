# Readers and writers. Know nothing about estimation.
add_subdirectory(trajectory)
add_subdirectory(recording)
