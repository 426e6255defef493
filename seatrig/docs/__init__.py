"""The model documentation (model.md), shipped inside the package as `seatrig.docs`."""
