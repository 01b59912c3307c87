# Picking, collision detection (Bullet) and behaviours arrive with the interaction issue;
# until then the module is an empty room with its place in the DAG.
vergence_module(interaction MODULES base stereo devices runtime)
