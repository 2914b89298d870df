# drivers/ipc: the driver <-> daemon shared-memory contract (issue 5).
