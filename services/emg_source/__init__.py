"""EMG source: synthetic operator (and, later, Myo and replay) publishing EMG, glove, tracker."""
