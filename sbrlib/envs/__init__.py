"""The gymnasium environments and the homework's face of the robot: the robot envs, the ball
chase, the homework's robot ``HomeworkRobot`` (its sheet calls it ``CartPole``), the robot's
recorded episode, the discrete motor commands and the sensor features. Imports the worlds and the
drawing below it.
"""
