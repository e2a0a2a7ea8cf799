# A class and the detector's confidence in it.
string class_id
float64 score
