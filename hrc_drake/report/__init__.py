"""The reproduction report: every paper claim beside what the simulation measured (`hrc-drake reproduce`)."""
