# Sources of this stage are added here.
