"""The data-source expert of the ant maze: OGBench's directional SAC ant, trained here (Sec. 5.2 data)."""
