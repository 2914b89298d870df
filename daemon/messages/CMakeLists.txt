# messages: the daemon's plain, fixed-size samples (what the loop hands to the
# DDS publisher thread and what the command thread hands to the loop) and the
# lock-free in-process queues between its threads. Header-only; no DDS, no
# YAML, so the loop and the DDS bridge can each depend on it alone.
softgrasp_add_library(messages INTERFACE PUBLIC softgrasp::core softgrasp::ipc)
