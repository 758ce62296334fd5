# sim/: Simbody swarm model (library) and the swarm_sim program.
