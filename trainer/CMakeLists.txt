# trainer: targets land here
