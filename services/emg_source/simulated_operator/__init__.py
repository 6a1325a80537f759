"""The simulated human: a hand that moves (scripted or free) with its glove angles and forearm
EMG from a forward model (operator.py, forward_model.py, hand_motion.py), the scenarios that
train and demonstrate each method, the pick-and-place study's novice with its body, perception
and constants (novice.py, body.py, perception.py, operator_constants.py), and the sources that
run it live or offline into a recording. Pure but for the sources' wiring; imports ``common``
only."""
