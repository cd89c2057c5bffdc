"""Tasks shared by the simulator and the real robot: observation, actions, reward.

A task turns Brick readings into an observation, an action index into motor
commands, and a transition into a reward. Whether an episode has ended is asked of an
``episode_over()`` callable, because only the world knows it: the simulator knows when
the robot left the mat, a real robot's user presses a button (as Vamplew did).
"""
